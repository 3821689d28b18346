"""Jinja2 templates for reports, summaries and handouts."""
