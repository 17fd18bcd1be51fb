"""The privileged expert: steering on the true gate poses."""
