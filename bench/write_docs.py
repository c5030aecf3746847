#!/usr/bin/env python3
"""Puts a bench script's Markdown table into a doc between its markers, replacing what was there:
<!-- NAME: begin (...) --> and <!-- NAME: end -->. Usage: write_docs.py TABLE.md DOC.md NAME"""
import sys

table_path, doc_path, name = sys.argv[1:4]
table = open(table_path).read().rstrip("\n")
doc = open(doc_path).read()
begin, end = f"<!-- {name}: begin", f"<!-- {name}: end -->"
i = doc.index("-->", doc.index(begin)) + len("-->")
j = doc.index(end, i)
open(doc_path, "w").write(doc[:i] + "\n" + table + "\n" + doc[j:])
