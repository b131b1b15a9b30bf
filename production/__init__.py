"""Production: from a genome, the build pack a person needs to print and assemble the robot."""
