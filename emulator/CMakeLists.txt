# The emulator layer.
