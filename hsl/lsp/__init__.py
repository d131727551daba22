"""The language server behind `hsl lsp`: diagnostics, hover, definitions, completion, fixes.

document (parse and check one open sketch) -> index (what each name denotes) -> hover,
complete, fixes (editor features) -> server (LSP over stdio, with pygls).
"""
