"""Scripted experts: task plans, the privileged robot oracle and the human demonstrator."""
