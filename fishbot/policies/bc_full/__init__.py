"""``--policy.type=bc_full``: see ``configuration_bc_full.py``."""
