"""Mature life and the generations: reproduction, inheritance, selection and the loop."""
