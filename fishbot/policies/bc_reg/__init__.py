"""``--policy.type=bc_reg``: see ``configuration_bc_reg.py``."""
