# Bullo & Murray's PD+FF tracking law. On SO(3): Remark 1, eq. 132, with Ψ = ψ(g_r⁻¹ g) and transport Ad_{g⁻¹ g_r}
# (pipeline/control/bullo_murray.py lists the corrections to the printed eq. 132). On S²: Remark 4 with Ψ = ψ∘E and
# the rotation about γ_r×γ carrying γ_r to γ as transport (pipeline/control/bullo_murray_s2.py). Gains from the
# experiment; the family is chosen by the experiment's manifold.
name: bullo_murray
law: bullo_murray
variant: exact
u_max: 1.0e6
