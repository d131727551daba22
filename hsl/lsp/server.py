"""`hsl lsp`: the language server (pygls), turning analyses into LSP messages and back.

Everything here is translation: positions (hsl's 1-based code-point spans <-> the client's
0-based UTF-16 positions), and hsl's diagnostics, hover text, completions and fixes into
lsprotocol types.  What a name means is decided in hsl.lsp.index, what is wrong in hsl.check.
"""

from __future__ import annotations

from pathlib import Path

from lsprotocol import types as T
from pygls.lsp.server import LanguageServer
from pygls.uris import from_fs_path, to_fs_path
from pygls.workspace.position_codec import ServerTextPosition, ServerTextRange

from .. import __version__
from ..errors import Diagnostic, HslError, Span
from ..syntax.format import format_source
from .complete import Item, complete
from .document import DocumentAnalysis, Analyzer
from .fixes import fixes_for
from .hover import hover_text
from .index import (FilePlace,
                    ManifestPlace)
from .workspace import Sketches, origin

SEVERITY = {"error": T.DiagnosticSeverity.Error, "warning": T.DiagnosticSeverity.Warning,
            "note": T.DiagnosticSeverity.Information}
COMPLETION_KIND = {"skill": T.CompletionItemKind.Function, "action": T.CompletionItemKind.Method,
                   "member": T.CompletionItemKind.EnumMember, "enum": T.CompletionItemKind.Enum,
                   "type": T.CompletionItemKind.TypeParameter,
                   "family": T.CompletionItemKind.Value,
                   "keyword": T.CompletionItemKind.Keyword,
                   "variable": T.CompletionItemKind.Variable}


class Positions:
    """Conversions between hsl spans and a client's positions for one analysed text."""

    def __init__(self, server: LanguageServer, lines: list[str]):
        self.server = server
        self.codec = server.workspace.position_codec
        self.lines = lines

    def range(self, span: Span) -> T.Range:
        if not span.line:  # about the whole file (too large, not UTF-8...)
            return T.Range(T.Position(0, 0), T.Position(0, 0))
        r = ServerTextRange(ServerTextPosition(span.line - 1, span.col - 1),
                            ServerTextPosition(span.end_line - 1, span.end_col - 1))
        return self.codec.range_to_client_units(self.lines, r)

    def point(self, p: T.Position) -> tuple[int, int]:
        """A client position as hsl's 1-based (line, column)."""
        s = self.codec.position_from_client_units(self.lines, p)
        return s.line + 1, s.character + 1

    def end(self) -> T.Position:
        return self.codec.position_to_client_units(
            self.lines, ServerTextPosition(len(self.lines) - 1, len(self.lines[-1])))


class HslLanguageServer(LanguageServer):
    def __init__(self, robot_dir: str | None = None):
        # Incremental sync: the client sends only what changed; pygls keeps the whole text.
        super().__init__("hsl", __version__,
                         text_document_sync_kind=T.TextDocumentSyncKind.Incremental)
        self.robot_dir = robot_dir
        self.analyzers: dict[str, Analyzer] = {}
        self.analyses: dict[str, DocumentAnalysis] = {}
        self.sketches = Sketches(robot_dir)  # the workspace's saved files, for references

    def analyse(self, uri: str, text: str, version: int | None) -> DocumentAnalysis:
        an = self.analyzers.get(uri)
        if an is None:
            an = self.analyzers[uri] = Analyzer(to_fs_path(uri) or uri, self.robot_dir)
        result = self.analyses[uri] = an.update(text)
        pos = Positions(self, result.lines)
        diags = [to_lsp(d, uri, pos) for d in result.diagnostics]
        self.text_document_publish_diagnostics(
            T.PublishDiagnosticsParams(uri=uri, version=version, diagnostics=diags))
        return result

    def roots(self) -> list[Path]:
        """The workspace's folders (or the one root of a client that names no folders)."""
        folders = [to_fs_path(f.uri) for f in self.workspace.folders.values()]
        folders = [f for f in folders if f] or [self.workspace.root_path]
        return [Path(f) for f in folders if f]

    def current(self, uri: str) -> tuple[DocumentAnalysis, Positions]:
        an = self.analyses.get(uri)
        if an is None:
            doc = self.workspace.get_text_document(uri)
            an = self.analyse(uri, doc.source, doc.version)
        return an, Positions(self, an.lines)


def to_lsp(d: Diagnostic, uri: str, pos: Positions) -> T.Diagnostic:
    rng = pos.range(d.span)
    related = [T.DiagnosticRelatedInformation(T.Location(uri, rng), d.hint)] if d.hint else None
    return T.Diagnostic(range=rng, message=d.message, severity=SEVERITY[d.severity],
                        code=d.code or None, source="hsl", related_information=related)


def _location(an: DocumentAnalysis, uri: str, pos: Positions,
              where: Span | FilePlace | ManifestPlace | None) -> T.Location | None:
    if isinstance(where, Span):
        return T.Location(uri, pos.range(where))
    if isinstance(where, FilePlace):
        return T.Location(where.path.as_uri(), Positions(pos.server, where.lines).range(where.span))
    if isinstance(where, ManifestPlace):
        p = T.Position(where.line - 1, where.col - 1)
        return T.Location(from_fs_path(str(where.path)), T.Range(p, p))
    return None


def _completion(item: Item) -> T.CompletionItem:
    return T.CompletionItem(
        label=item.label, kind=COMPLETION_KIND.get(item.kind), detail=item.detail or None,
        insert_text=item.snippet, insert_text_format=T.InsertTextFormat.Snippet
        if item.snippet else None)


def _symbols(an: DocumentAnalysis, pos: Positions) -> list[T.DocumentSymbol]:
    out: list[T.DocumentSymbol] = []
    if an.module is None:
        return out
    for e in an.module.enums:
        kids = [T.DocumentSymbol(m.text, T.SymbolKind.EnumMember, pos.range(m.span),
                                 pos.range(m.span)) for m in e.members]
        out.append(T.DocumentSymbol(e.name.text, T.SymbolKind.Enum, pos.range(e.name.span),
                                    pos.range(e.name.span), children=kids))
    for c in an.module.consts:
        out.append(T.DocumentSymbol(c.name.text, T.SymbolKind.Constant, pos.range(c.span),
                                    pos.range(c.name.span)))
    for t in an.module.tasks:
        out.append(T.DocumentSymbol(t.name.text, T.SymbolKind.Event, pos.range(t.name.span),
                                    pos.range(t.name.span), detail=f"= {t.root.callee.text}(...)"))
    for s in an.module.skills:
        whole = pos.range(s.name.span.to(s.body.span))
        whole.start = T.Position(whole.start.line, 0)
        params = [T.DocumentSymbol(p.name.text, T.SymbolKind.Variable, pos.range(p.span),
                                   pos.range(p.name.span), detail=p.type.text) for p in s.params]
        out.append(T.DocumentSymbol(s.name.text, T.SymbolKind.Function, whole,
                                    pos.range(s.name.span), children=params,
                                    detail="hole" if s.is_hole else None))
    out.sort(key=lambda d: (d.range.start.line, d.range.start.character))
    return out


def make_server(robot_dir: str | None = None) -> HslLanguageServer:
    ls = HslLanguageServer(robot_dir)

    @ls.feature(T.TEXT_DOCUMENT_DID_OPEN)
    def did_open(server: HslLanguageServer, params: T.DidOpenTextDocumentParams):
        doc = params.text_document
        server.analyse(doc.uri, doc.text, doc.version)

    @ls.feature(T.TEXT_DOCUMENT_DID_CHANGE)
    def did_change(server: HslLanguageServer, params: T.DidChangeTextDocumentParams):
        doc = server.workspace.get_text_document(params.text_document.uri)
        server.analyse(doc.uri, doc.source, params.text_document.version)

    @ls.feature(T.TEXT_DOCUMENT_DID_CLOSE)
    def did_close(server: HslLanguageServer, params: T.DidCloseTextDocumentParams):
        uri = params.text_document.uri
        server.analyzers.pop(uri, None)
        server.analyses.pop(uri, None)
        server.text_document_publish_diagnostics(T.PublishDiagnosticsParams(uri, []))

    @ls.feature(T.TEXT_DOCUMENT_HOVER)
    def hover(server: HslLanguageServer, params: T.HoverParams):
        an, pos = server.current(params.text_document.uri)
        occ = an.index.at(*pos.point(params.position))
        text = hover_text(an, occ) if occ else None
        if occ is None or not text:
            return None
        return T.Hover(T.MarkupContent(T.MarkupKind.Markdown, text), pos.range(occ.span))

    @ls.feature(T.TEXT_DOCUMENT_DEFINITION)
    def definition(server: HslLanguageServer, params: T.DefinitionParams):
        uri = params.text_document.uri
        an, pos = server.current(uri)
        occ = an.index.at(*pos.point(params.position))
        return _location(an, uri, pos, an.index.definition(occ.symbol)) if occ else None

    @ls.feature(T.TEXT_DOCUMENT_REFERENCES)
    def references(server: HslLanguageServer, params: T.ReferenceParams):
        uri = params.text_document.uri
        an, pos = server.current(uri)
        occ = an.index.at(*pos.point(params.position))
        if occ is None:
            return None
        keep_decl = params.context.include_declaration
        target = origin(occ.symbol, an.index, an.path)
        if target is None:  # named in this file only
            return [T.Location(uri, pos.range(o.span)) for o in an.index.references(occ.symbol)
                    if keep_decl or not o.is_definition]
        return [T.Location(u, Positions(server, a.lines).range(o.span))
                for u, a, o in server.sketches.references(target, dict(server.analyses),
                                                          server.roots())
                if keep_decl or not o.is_definition]

    @ls.feature(T.TEXT_DOCUMENT_DOCUMENT_SYMBOL)
    def document_symbols(server: HslLanguageServer, params: T.DocumentSymbolParams):
        an, pos = server.current(params.text_document.uri)
        return _symbols(an, pos)

    @ls.feature(T.TEXT_DOCUMENT_COMPLETION,
                T.CompletionOptions(trigger_characters=[".", " ", "("]))
    def completion(server: HslLanguageServer, params: T.CompletionParams):
        uri = params.text_document.uri
        doc = server.workspace.get_text_document(uri)
        an, _ = server.current(uri)
        if an.text != doc.source:  # the newest text: what precedes the cursor matters here
            an = server.analyse(uri, doc.source, doc.version)
        pos = Positions(server, an.lines)
        items = complete(an, *pos.point(params.position))
        return T.CompletionList(is_incomplete=False, items=[_completion(i) for i in items])

    @ls.feature(T.TEXT_DOCUMENT_FORMATTING)
    def formatting(server: HslLanguageServer, params: T.DocumentFormattingParams):
        uri = params.text_document.uri
        doc = server.workspace.get_text_document(uri)
        try:
            new = format_source(doc.source, to_fs_path(uri) or uri)
        except HslError:
            return None  # the diagnostics already say why it does not parse
        if new == doc.source:
            return []
        pos = Positions(server, DocumentAnalysis(doc.source, uri, [], None, None, None).lines)
        return [T.TextEdit(T.Range(T.Position(0, 0), pos.end()), new)]

    @ls.feature(T.TEXT_DOCUMENT_CODE_ACTION,
                T.CodeActionOptions(code_action_kinds=[T.CodeActionKind.QuickFix]))
    def code_action(server: HslLanguageServer, params: T.CodeActionParams):
        uri = params.text_document.uri
        an, pos = server.current(uri)
        want = params.range
        out = []
        for d in an.diagnostics:
            r = pos.range(d.span)
            if (r.end.line, r.end.character) < (want.start.line, want.start.character) or \
                    (r.start.line, r.start.character) > (want.end.line, want.end.character):
                continue
            for fix in fixes_for(an, d):
                edits = [T.TextEdit(pos.range(s), text) for s, text in fix.edits]
                out.append(T.CodeAction(
                    fix.title, kind=T.CodeActionKind.QuickFix,
                    diagnostics=[to_lsp(d, uri, pos)], is_preferred=fix.preferred or None,
                    edit=T.WorkspaceEdit(changes={uri: edits})))
        return out

    return ls


def serve(robot_dir: str | None = None) -> None:
    """Run the server on stdin/stdout until the client says exit."""
    make_server(robot_dir).start_io()

