#!/usr/bin/env python3
"""Inline-aware inclusive instruction counts from a callgrind profile (`--dump-instr=yes`).

With fat LTO most of the crate is inlined into a few functions, so callgrind_annotate's
per-function counts say little. This maps every counted instruction to its chain of inlined
frames (`addr2line -i`, from the binary's debug info: build with CARGO_PROFILE_RELEASE_DEBUG=1),
so that any function, inlined or not, gets its inclusive count: its own instructions plus the
calls made from within it. docs/performance.md ("Where the solve stage goes") shows its use.

  python3 benches/callgrind-inline.py PROFILE BINARY frames [N]     the N largest inclusive counts
  python3 benches/callgrind-inline.py PROFILE BINARY within FUNC    FUNC's count split by the
                                                                    frames inlined into it and the
                                                                    calls it makes
  python3 benches/callgrind-inline.py PROFILE BINARY callsto FUNC   the calls to FUNC (a function
                                                                    that is not inlined), by the
                                                                    inlined context they come from
FUNC is a full path without generic arguments, e.g. ddpp::informativity::assess.
"""
import re
import subprocess
import sys
from collections import defaultdict


def short(name):
    """The name without generic arguments or hash: `QR<T,R,C>::new` -> `QR::new`."""
    out, depth = [], 0
    for ch in name:
        if ch == '<':
            depth += 1
        elif ch == '>':
            depth = max(0, depth - 1)
        elif depth == 0:
            out.append(ch)
    s = re.sub(r'::h[0-9a-f]{16}$', '', ''.join(out))
    return s.strip() or name


def load(path, binary):
    """Self counts per instruction address and call counts per (address, callee), for the
    instructions of `binary`; the total over every object."""
    objs, names = {}, {}
    ob = fn = pending = None
    last = [0, 0]
    selfc, callc = defaultdict(int), defaultdict(int)
    total = 0

    def position(tok, i):
        if tok[0] == '+':
            last[i] += int(tok[1:], 0)
        elif tok[0] == '-':
            last[i] -= int(tok[1:], 0)
        elif tok != '*':
            last[i] = int(tok, 0)
        return last[i]

    with open(path) as f:
        for line in f:
            line = line.rstrip('\n')
            if not line:
                continue
            m = re.match(r'^(c?ob)=\((\d+)\)(?: (.*))?$', line)
            if m:
                kind, ident, name = m.groups()
                if name:
                    objs[ident] = name
                if kind == 'ob':
                    ob = objs[ident]
                continue
            m = re.match(r'^(c?fn)=\((\d+)\)(?: (.*))?$', line)
            if m:
                kind, ident, name = m.groups()
                if name:
                    names[ident] = short(name)
                if kind == 'fn':
                    fn = names[ident]
                else:
                    pending = names[ident]
                continue
            if re.match(r'^(fl|fi|fe|cfi|cfl)=', line):
                continue
            if line.startswith('calls='):
                # The next line: the call's position and inclusive count.
                parts = next(f).split()
                a = position(parts[0], 0)
                position(parts[1], 1)
                if ob and ob.endswith(binary):
                    callc[(a, pending)] += int(parts[2])
                continue
            if line[0].isdigit() or line[0] in '+-*':
                parts = line.split()
                if len(parts) < 3:
                    continue
                a = position(parts[0], 0)
                position(parts[1], 1)
                total += int(parts[2])
                if ob and ob.endswith(binary):
                    selfc[a] += int(parts[2])
    return selfc, callc, total


def inline_chains(binary, addrs):
    """Address -> inlined frames, innermost first."""
    text = subprocess.run(['addr2line', '-a', '-i', '-f', '-C', '-e', binary], input='\n'.join(hex(a) for a in addrs) + '\n',
                          capture_output=True, text=True, check=True).stdout.split('\n')
    chain, cur, i = {}, None, 0
    while i < len(text):
        line = text[i]
        if line.startswith('0x'):
            cur = int(line, 16)
            chain[cur] = []
            i += 1
        elif cur is not None and line:
            chain[cur].append(short(line))
            i += 2  # the name, then its file:line
        else:
            i += 1
    return chain


def main():
    if len(sys.argv) < 4:
        print(__doc__)
        sys.exit(2)
    path, binary, cmd = sys.argv[1], sys.argv[2], sys.argv[3]
    selfc, callc, total = load(path, binary.split('/')[-1])
    chain = inline_chains(binary, sorted(set(selfc) | {a for a, _ in callc}))
    cost = defaultdict(int)
    for a, v in selfc.items():
        cost[a] += v
    for (a, _), v in callc.items():
        cost[a] += v
    if cmd == 'frames':
        incl = defaultdict(int)
        for a, v in cost.items():
            for name in set(chain.get(a, [])):
                incl[name] += v
        n = int(sys.argv[4]) if len(sys.argv) > 4 else 60
        for name, v in sorted(incl.items(), key=lambda x: -x[1])[:n]:
            print(f'{v:>13,} {100 * v / total:6.2f}%  {name}')
    elif cmd == 'within':
        want = sys.argv[4]
        split = defaultdict(int)
        for a, v in selfc.items():
            ch = chain.get(a, [])
            if want in ch:
                k = ch.index(want)
                split['inline ' + (ch[k - 1] if k > 0 else '(own code)')] += v
        for (a, callee), v in callc.items():
            ch = chain.get(a, [])
            if want in ch:
                k = ch.index(want)
                split[('inline ' + ch[k - 1]) if k > 0 else ('call ' + callee)] += v
        whole = sum(split.values())
        for name, v in sorted(split.items(), key=lambda x: -x[1]):
            if v > whole * 0.002:
                print(f'{v:>13,} {100 * v / max(whole, 1):6.2f}%  {name}')
        print(f'{whole:,} in {want}')
    elif cmd == 'callsto':
        want = sys.argv[4]
        ctx = defaultdict(int)
        for (a, callee), v in callc.items():
            if callee == want:
                ctx[' < '.join([x for x in chain.get(a, []) if x.startswith('ddpp')][:4])] += v
        for name, v in sorted(ctx.items(), key=lambda x: -x[1]):
            print(f'{v:>13,} {100 * v / total:6.2f}%  {name}')
    else:
        print(__doc__)
        sys.exit(2)
    print(f'total {total:,}')


main()
