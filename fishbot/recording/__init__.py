"""Recording the privileged expert as LeRobot v3 datasets (``fishbot-record``)."""
