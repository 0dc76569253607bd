"""curiosity_rl: curiosity-driven loco-manipulation (Schwarke et al., CoRL 2023) on MuJoCo 4 and rsl_rl."""

__version__ = "0.1.0"
