# The can_io layer.
