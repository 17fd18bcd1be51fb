"""``--policy.type=gate_expert``: see ``configuration_gate_expert.py``."""
