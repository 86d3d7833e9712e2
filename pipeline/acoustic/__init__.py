"""The acoustic stage: Rayleigh radiation of the wheel, SPL at 1 m and maps (§2.5, eq 11-12)."""
