"""The arena PC: overhead-camera tracking, fitness and mating servers, store and dashboard."""
