# Theorem 1 (thm11) literally as printed, with the example's printed formulas too: thm11's printed signs and terms
# evaluated with the printed error map and tensors (S²: eq. 126 and its tensors, P_{D_E} = −Ê² of eq. 125; L: confige
# with the printed onet/twot). See pipeline/control/agat_embedded.py and ERRATA.md ("How the variants depart from
# the printed text").
name: agat_literal
law: agat
variant: literal
u_max: 1.0e6
