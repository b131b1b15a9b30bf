"""Thesis studies in the twin: config files, evaluation backends, SQLite results and reports."""
