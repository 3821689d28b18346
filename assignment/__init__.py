"""Assignments as data: questions, points, answer names, aliases, mistake sentences."""
