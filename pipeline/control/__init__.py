"""The paper's control objects, as per-state numba kernels with batch wrappers: navigation functions (``navigation``),
error maps and their tensors (``error_maps``), and the laws, named ``<law>_<space>``: Theorem 1 on an embedded
manifold (``agat_embedded``: S² and L), Theorem 2 on SO(3) (``agat_so3``), the Bullo–Murray law on SO(3)
(``bullo_murray_so3``, eq. 132) and on S² (``bullo_murray_s2``, Remark 4). The closed loop of each family (dynamics +
law) is a per-state kernel in ``<family>_loop`` (``s2_loop``, ``lissajous_loop``, ``so3_loop``); ``closed_loop``
dispatches on a family code for the compiled integrator (``test_systems``: the integrator's test families).

May import: ``pipeline.geometry``, ``pipeline.spec``. Each law is also a small frozen callable (``Agat``, ``AgatLie``,
``BulloMurray``, ``BulloMurrayS2``): built once from its gains and geometry, called on states (batch API), with its own
Lyapunov function. No files, no Hydra.
"""
