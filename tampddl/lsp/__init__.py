"""`tampddl lsp`: the language server (analysis, navigation, the LSP wiring)."""
