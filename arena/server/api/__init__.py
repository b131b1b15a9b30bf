"""The arena's HTTP API: one blueprint per concern, JSON in and out."""
