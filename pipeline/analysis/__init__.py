"""Analysis of results (pure functions on arrays): run metrics (``run_metrics``: errors at fixed times, settling time,
effort norms) and basin-study summaries (``basin``: outcome fractions, Wilson intervals).

May import: ``pipeline.sim`` (outcome names), ``pipeline.spec``. No files.
"""
