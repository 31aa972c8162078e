# Copyright 2026 The leg_controller Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""The Markdown docs a user reads: their links resolve and their commands parse.

Checked in README.md, CHANGELOG.md, bench/README.md and docs/**/*.md:

* every relative link and image (inline ``[text](target)`` and reference definitions
  ``[name]: target``, outside code) names a file or directory that exists, and its
  ``#anchor``, when the target is Markdown, is a heading of that file by GitHub's slug
  rules (lower case, punctuation but ``-`` and ``_`` dropped, spaces to ``-``, ``-1``,
  ``-2`` ... for repeated headings) or an explicit ``<a name=...>``/``id=...``. External
  links (``https:``, ``mailto:``, ...) are not fetched.
* every ``hexapod ...`` command line in a fenced shell code block (no info string, or
  ``bash``, ``sh``, ``shell``, ``console``) parses with the real ``hexapod`` argument parser
  (``leg_controller.cli.build_parser``): a leading ``$ `` is dropped, backslash continuations
  are joined, ``# ...`` comments dropped, and ``&&``, ``||``, ``;`` and ``|`` split a line
  into commands. No line is skipped for placeholders: where a doc needs one it writes a
  plain word that argparse takes as a value (``BAG``, ``FILE``), never ``<...>`` or
  ``[...]``, so that an unknown or misspelt flag always fails here.

Self-tests run both checks on deliberately broken text, so a checker that silently stopped
finding links or commands fails instead of passing everything.
"""

import contextlib
import io
import json
from pathlib import Path
import re
import shlex
from typing import Dict, Iterator, List, Optional, Set, Tuple
from urllib.parse import unquote

import pytest

from leg_controller.cli import build_parser

pytestmark = pytest.mark.unit

REPO = Path(__file__).resolve().parent.parent

README_MAX_LINES = 200
"""The README is an introduction of at most ~200 lines; the rest is in docs/."""

SHELL_INFO = ('', 'bash', 'sh', 'shell', 'console')
"""Info strings of the fenced code blocks whose lines are commands."""

_FENCE = re.compile(r'^ {0,3}(`{3,}|~{3,})\s*([^`\s]*)')
_HEADING = re.compile(r'^ {0,3}(#{1,6})\s+(.*?)\s*#*\s*$')
_INLINE_LINK = re.compile(
    r'!?\[(?:[^\[\]\\]|\\.|\[[^\]]*\])*\]\(\s*<?([^)\s>]*)>?(?:\s+"[^"]*")?\s*\)')
_REFERENCE_DEF = re.compile(r'^ {0,3}\[[^\]]+\]:\s*<?(\S+?)>?(?:\s+"[^"]*")?\s*$')
_CODE_SPAN = re.compile(r'(`+)(?:(?!\1).)+?\1')
_HTML_ANCHOR = re.compile(r'<a\s[^>]*\b(?:name|id)="([^"]+)"', re.I)
_SCHEME = re.compile(r'^[a-z][a-z0-9+.-]*:', re.I)
_SEPARATORS = ('&&', '||', ';', '|')


def doc_files() -> List[Path]:
    """Return the Markdown files a user reads."""
    files = [REPO / 'README.md', REPO / 'CHANGELOG.md', REPO / 'bench' / 'README.md']
    return files + sorted((REPO / 'docs').rglob('*.md'))


Lines = List[Tuple[int, str]]
"""Numbered lines of a Markdown file."""


def split_blocks(text: str) -> Tuple[Lines, List[Tuple[str, Lines]]]:
    """Split Markdown into prose lines and fenced code blocks.

    Returns:
        ``(prose, blocks)``: the numbered lines outside fences, and per fenced block its
        info string and numbered lines.

    """
    prose: Lines = []
    blocks: List[Tuple[str, Lines]] = []
    fence: Optional[str] = None
    for number, line in enumerate(text.splitlines(), 1):
        match = _FENCE.match(line)
        if fence is None:
            if match:
                fence = match.group(1)
                blocks.append((match.group(2).lower(), []))
            else:
                prose.append((number, line))
        elif match and match.group(1)[0] == fence[0] and len(match.group(1)) >= len(fence) \
                and not match.group(2):
            fence = None
        else:
            blocks[-1][1].append((number, line))
    return prose, blocks


def github_slug(heading: str) -> str:
    """Return the anchor GitHub gives a heading's text."""
    text = re.sub(r'!?\[([^\]]*)\]\([^)]*\)', r'\1', heading)  # a link: its text
    text = re.sub(r'<[^>]+>', '', text).strip().lower()
    text = re.sub(r'[^\w\- ]', '', text)  # \w keeps letters, digits and '_'
    return text.replace(' ', '-')


def anchors(text: str) -> Set[str]:
    """Return every anchor of a Markdown text: its headings' slugs and explicit anchors."""
    found: Set[str] = set()
    seen: Dict[str, int] = {}
    prose, _ = split_blocks(text)
    for _, line in prose:
        found.update(_HTML_ANCHOR.findall(line))
        match = _HEADING.match(line)
        if match:
            slug = github_slug(match.group(2))
            count = seen.get(slug, 0)
            seen[slug] = count + 1
            found.add(slug if count == 0 else f'{slug}-{count}')
    return found


def links(text: str) -> Iterator[Tuple[int, str]]:
    """Yield ``(line number, target)`` of every link outside code."""
    prose, _ = split_blocks(text)
    for number, line in prose:
        definition = _REFERENCE_DEF.match(line)
        if definition:
            yield number, definition.group(1)
            continue
        for match in _INLINE_LINK.finditer(_CODE_SPAN.sub('', line)):
            yield number, match.group(1)


def link_problems(path: Path, text: str) -> List[str]:
    """Return a line per link of ``text`` (the contents of ``path``) that does not resolve."""
    problems = []
    for number, target in links(text):
        if not target or _SCHEME.match(target):
            continue
        where = f'{path.relative_to(REPO) if path.is_relative_to(REPO) else path}:{number}'
        file_part, _, anchor = unquote(target).partition('#')
        if not file_part:  # an anchor in this file
            if anchor not in anchors(text):
                problems.append(f'{where}: {target}: no heading with the anchor #{anchor}')
            continue
        resolved = REPO / file_part.lstrip('/') if file_part.startswith('/') \
            else path.parent / file_part
        if not resolved.exists():
            problems.append(f'{where}: {target}: no such file or directory')
        elif anchor and resolved.suffix == '.md' \
                and anchor not in anchors(resolved.read_text(encoding='utf-8')):
            problems.append(f'{where}: {target}: no heading with the anchor #{anchor}')
    return problems


def command_lines(text: str) -> Iterator[Tuple[int, List[str]]]:
    """Yield ``(line number, arguments)`` of every ``hexapod`` command in shell code blocks."""
    _, blocks = split_blocks(text)
    for info, lines in blocks:
        if info not in SHELL_INFO:
            continue
        pending = ''
        start = 0
        for number, line in lines:
            if not pending:
                start = number
                line = line.lstrip()
                if line.startswith('$ '):
                    line = line[2:]
            if line.rstrip().endswith('\\'):
                pending += line.rstrip()[:-1] + ' '
                continue
            joined, pending = pending + line, ''
            try:
                tokens = shlex.split(joined, comments=True)
            except ValueError as exc:  # unbalanced quotes
                yield start, ['<shlex>', f'{exc}: {joined}']
                continue
            for command in _split_commands(tokens):
                while command and re.match(r'^[A-Za-z_][A-Za-z0-9_]*=', command[0]):
                    command = command[1:]  # an environment assignment before the command
                if command and Path(command[0]).name == 'hexapod':
                    yield start, command[1:]


def _split_commands(tokens: List[str]) -> Iterator[List[str]]:
    command: List[str] = []
    for token in tokens:
        if token in _SEPARATORS:
            yield command
            command = []
        else:
            command.append(token)
    yield command


@pytest.fixture(scope='module')
def parser():
    """Return the real ``hexapod`` argument parser."""
    return build_parser()


def parse_problem(parser, args: List[str]) -> Optional[str]:
    """Return why ``hexapod ARGS`` does not parse, or None (``--help`` counts as parsing)."""
    if args[:1] == ['<shlex>']:
        return args[1]
    out, err = io.StringIO(), io.StringIO()
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            parser.parse_args(args)
    except SystemExit as exc:
        if exc.code not in (0, None):
            return err.getvalue().strip().splitlines()[-1] if err.getvalue() else str(exc)
    return None


def command_problems(parser, path: Path, text: str) -> Tuple[int, List[str]]:
    """Return how many ``hexapod`` commands ``text`` holds and a line per one that fails."""
    count, problems = 0, []
    for number, args in command_lines(text):
        count += 1
        problem = parse_problem(parser, args)
        if problem:
            where = path.relative_to(REPO) if path.is_relative_to(REPO) else path
            problems.append(f'{where}:{number}: hexapod {shlex.join(args)}: {problem}')
    return count, problems


def _name(path: Path) -> str:
    return str(path.relative_to(REPO))


@pytest.mark.parametrize('path', doc_files(), ids=_name)
def test_every_relative_link_and_anchor_resolves(path):
    problems = link_problems(path, path.read_text(encoding='utf-8'))
    assert not problems, '\n'.join(problems)


@pytest.mark.parametrize('path', doc_files(), ids=_name)
def test_every_hexapod_command_parses(parser, path):
    _, problems = command_problems(parser, path, path.read_text(encoding='utf-8'))
    assert not problems, '\n'.join(problems)


def test_the_docs_hold_commands_and_links(parser):
    # The README's first steps and the how-to guides hold hexapod commands, and the docs
    # link to each other: an extractor that finds nothing would pass everything above.
    readme = (REPO / 'README.md').read_text(encoding='utf-8')
    assert command_problems(parser, REPO / 'README.md', readme)[0] >= 5
    total = sum(command_problems(parser, p, p.read_text(encoding='utf-8'))[0]
                for p in doc_files())
    assert total >= 30
    assert sum(1 for p in doc_files() for _ in links(p.read_text(encoding='utf-8'))) >= 100


def test_the_docs_index_links_every_page():
    index = REPO / 'docs' / 'README.md'
    linked = {(index.parent / unquote(t).partition('#')[0]).resolve()
              for _, t in links(index.read_text(encoding='utf-8')) if not _SCHEME.match(t)}
    pages = {p.resolve() for p in (REPO / 'docs').rglob('*.md')} - {index.resolve()}
    assert not sorted(str(p.relative_to(REPO)) for p in pages - linked)


def test_the_readme_is_short():
    lines = (REPO / 'README.md').read_text(encoding='utf-8').count('\n')
    assert lines <= README_MAX_LINES, f'README.md has {lines} lines: move detail into docs/'


def test_bench_results_are_dated_json():
    files = sorted((REPO / 'bench' / 'results').glob('*.json'))
    assert files
    for f in files:
        data = json.loads(f.read_text(encoding='utf-8'))
        assert re.fullmatch(r'\d{4}-\d{2}-\d{2}_[a-z0-9_]+\.json', f.name), f.name
        assert data['date'] == f.name[:10], f.name
        assert data['source'] and data['bench'] and data['measurements'], f.name


# Self-tests: the checks find what they are for.

def test_a_broken_link_or_anchor_is_found(tmp_path):
    (tmp_path / 'other.md').write_text('# A title, with `code`\n\n## Twice\n\n## Twice\n')
    doc = tmp_path / 'doc.md'
    text = ('# Here\n\n[ok](other.md#a-title-with-code) [ok](other.md#twice-1) [ok](#here)\n'
            '[gone](missing.md) ![gone](img/none.png)\n'
            '[bad anchor](other.md#no-such) [bad](#nowhere)\n'
            '[web](https://example.com/x) `[code](missing.md)`\n\n'
            '```bash\ncat [x](missing.md)\n```\n\n'
            '[ref]: missing2.md\n')
    problems = link_problems(doc, text)
    assert len(problems) == 5, problems
    joined = '\n'.join(problems)
    for target in ('missing.md', 'img/none.png', '#no-such', '#nowhere', 'missing2.md'):
        assert target in joined


def test_an_unknown_flag_or_subcommand_is_found(parser, tmp_path):
    text = ('```bash\n'
            '.venv/bin/hexapod run --duration 20   # a comment\n'
            '$ hexapod analyze BAG --json out.json\n'
            'hexapod run --ticks 10 \\\n    --no-such-flag\n'
            'hexapod run --mode sideways\n'
            'make demo && hexapod nosuchcommand\n'
            'ROS_DOMAIN_ID=7 hexapod run --help\n'
            '```\n\n```text\nhexapod run: leg_L2 died (output, not a command)\n```\n')
    count, problems = command_problems(parser, tmp_path / 'doc.md', text)
    assert count == 6
    assert len(problems) == 3, problems
    assert 'unrecognized arguments: --no-such-flag' in problems[0]
    assert 'sideways' in problems[1]
    assert 'nosuchcommand' in problems[2]


def test_slugs_follow_github():
    assert github_slug('[0.2.0] - 2026-12-17') == '020---2026-12-17'
    assert github_slug('Body velocity on `cmd_vel`') == 'body-velocity-on-cmd_vel'
    assert github_slug('Walking the simulated body: `hexapod run --sim`') == \
        'walking-the-simulated-body-hexapod-run---sim'
    assert github_slug('What the fits say (*Aretaon*, one animal)') == \
        'what-the-fits-say-aretaon-one-animal'
