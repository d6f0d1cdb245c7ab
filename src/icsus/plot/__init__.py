"""Every figure of icsus, drawn from the results of the layers below (the plot layer, above the analyses: ARCHITECTURE.md)."""
