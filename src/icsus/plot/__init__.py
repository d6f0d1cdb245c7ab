"""Figure style and saving (the plot layer, below the engine: ARCHITECTURE.md)."""
