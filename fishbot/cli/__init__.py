"""Command-line tools: ``fishbot-demo``, ``fishbot-record``, ``fishbot-inspect``."""
