# The realtime layer.
