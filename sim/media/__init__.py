"""Pictures and videos of the twin: renders, video files, visual styles."""
