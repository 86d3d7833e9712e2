"""The acoustic stage: Rayleigh radiation of the wheel, SPL at 1 m, SPL maps (paper §2.5, eq 11-12)."""
