"""``--policy.type=cmvae``: see ``configuration_cmvae.py``."""
