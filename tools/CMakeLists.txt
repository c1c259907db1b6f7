# Offline generators and converters (deterministic; their outputs are committed).
