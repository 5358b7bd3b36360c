"""shellfe: nonlinear isogeometric Kirchhoff-Love shell engine with contact (under construction)."""
