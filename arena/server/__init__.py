"""The arena server: trails and fitness, store, HTTP API, 2016 TCP protocol, dashboard."""
