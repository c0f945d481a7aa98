"""State estimation on the generated model (``dualsteer.estimation``)."""
