"""Figures and files made from stored results, for commands and notebooks alike."""
