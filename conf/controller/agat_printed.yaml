# Theorem 1 (thm11) with its printed signs and terms, evaluated with the corrected error map and tensors
# ("printed signs, corrected tensors"; see ERRATA.md). agat_literal also uses the printed tensors.
name: agat_printed
law: agat
variant: printed
u_max: 1.0e6
