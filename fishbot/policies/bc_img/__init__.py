"""``--policy.type=bc_img``: see ``configuration_bc_img.py``."""
