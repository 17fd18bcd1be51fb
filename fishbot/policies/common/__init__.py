"""Model pieces, config fields and policy plumbing shared by fishbot's image policies (not a policy type)."""
