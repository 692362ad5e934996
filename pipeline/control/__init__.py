"""The paper's control objects: navigation functions (``navigation``), error maps and their tensors (``error_maps``),
Theorem 1's law on an embedded manifold (``agat``), Theorem 2's law on SO(3) (``agat_lie``), the Bullo–Murray law on
SO(3) (``bullo_murray``, eq. 132) and on S² (``bullo_murray_s2``, Remark 4).

May import: ``pipeline.geometry``, ``pipeline.spec``. Each law is a small frozen callable (``Agat``, ``AgatLie``,
``BulloMurray``, ``BulloMurrayS2``): built once from its gains and geometry, called on states, with its own Lyapunov
function. No files, no Hydra.
"""
