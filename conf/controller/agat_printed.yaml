# Theorem 1 (thm11) literally as printed, term by term, with its printed signs (see ERRATA.md).
name: agat_printed
law: agat
variant: printed
u_max: 1.0e6
