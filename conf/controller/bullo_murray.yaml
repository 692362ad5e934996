# Bullo & Murray's PD+FF law (Remark 1, eq. 132) on SO(3) with Ψ = ψ(g_r⁻¹ g) and transport Ad_{g⁻¹ g_r}
# (pipeline/control/bullo_murray.py lists the corrections to the printed eq. 132). Gains from the experiment.
name: bullo_murray
law: bullo_murray
variant: exact
u_max: 1.0e6
