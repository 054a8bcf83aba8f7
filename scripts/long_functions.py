#!/usr/bin/env python3
# The product's longest functions (free functions and methods, by brace matching): `scripts/long_functions.py [N]`
# prints the N longest (default 12) as (lines, file, line, signature). Issue 18's rule: none over 150.
import re, glob, os, sys
root = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..')
files=[f for pat in ['src/**/*.cpp','src/**/*.h','synth/**/*.cpp','midi/**/*.cpp','tabs/**/*.cpp','include/**/*.h'] for f in glob.glob(os.path.join(root, pat), recursive=True)]
ctrl=re.compile(r'^\s*(if|for|while|switch|else|catch|do|try|namespace|struct|class|enum|union)\b|^\s*\}|=\s*\[|\[&?\]|return\b')
sig=re.compile(r'^\s*[A-Za-z_~][\w:<>,\s\*&~\[\]]*\(.*\)\s*(const)?\s*(noexcept)?\s*(override)?\s*(->\s*[\w:<>]+)?\s*(:\s*.*)?\{\s*$')
res=[]
for f in files:
    L=open(f,errors='replace').read().split('\n')
    i=0
    while i<len(L):
        l=L[i]
        if sig.match(l) and not ctrl.match(l):
            depth=0; k=i
            while k<len(L):
                depth+=L[k].count('{')-L[k].count('}')
                if depth<=0 and k>i: break
                if depth<=0 and k==i and '}' in L[k]: break
                k+=1
            n=k-i+1
            res.append((n,os.path.relpath(f, root),i+1,l.strip()[:90]))
        i+=1
for r in sorted(res, reverse=True)[:int(sys.argv[1]) if len(sys.argv) > 1 else 12]:
    print(r)
