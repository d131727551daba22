#!/usr/bin/env bash
# Build the VS Code extension: editors/vscode/hsl.vsix (install it with
# `code --install-extension editors/vscode/hsl.vsix`).  Needs node and npm; the packaging
# tool (@vscode/vsce) and the language client come from package-lock.json.
set -euo pipefail
cd "$(dirname "$0")"
npm ci --no-audit --no-fund
npx --no-install vsce package --allow-missing-repository --skip-license --out hsl.vsix
