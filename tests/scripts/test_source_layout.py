#!/usr/bin/env python3
"""The source tree keeps the shape docs/architecture.md describes (issue 27):

- core/numerics has no source or header directly in src/ or include/cicada/numerics/: every kernel
  sits in the folder of its domain, and every domain folder is in core/numerics/README.md's map;
- no file in core/ is named *support*, *util* or *helpers* (a name says what a file holds);
- the layering holds: numerics includes neither the runtime nor the SDK's C++ layer; plugins do not
  include the runtime; the runtime does not include a host.

Run from anywhere: the repository is this file's grandparent's parent (or CICADA_SOURCE_DIR).
"""
import os
import re
import sys
import unittest

ROOT = os.environ.get("CICADA_SOURCE_DIR") or os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]([^>"]+)[>"]', re.M)


def files_under(folder, suffixes=(".hpp", ".cpp", ".h", ".c")):
    for base, _, names in os.walk(os.path.join(ROOT, folder)):
        for n in names:
            if n.endswith(suffixes):
                yield os.path.join(base, n)


def includes_of(path):
    with open(path, encoding="utf-8", errors="replace") as f:
        return INCLUDE.findall(f.read())


class SourceLayout(unittest.TestCase):
    def test_numerics_by_domain(self):
        for folder in ("core/numerics/src", "core/numerics/include/cicada/numerics"):
            loose = [n for n in os.listdir(os.path.join(ROOT, folder)) if os.path.isfile(os.path.join(ROOT, folder, n))]
            self.assertEqual(loose, [], f"{folder} holds files outside a domain folder")

    def test_every_domain_in_the_readme(self):
        with open(os.path.join(ROOT, "core/numerics/README.md"), encoding="utf-8") as f:
            readme = f.read()
        inc = os.path.join(ROOT, "core/numerics/include/cicada/numerics")
        for base, dirs, names in os.walk(inc):
            if any(n.endswith(".hpp") for n in names):
                domain = os.path.relpath(base, inc)
                self.assertIn(f"`{domain}/`", readme, f"domain {domain} is not in core/numerics/README.md")

    def test_no_grab_bag_names(self):
        bad = [os.path.relpath(p, ROOT) for p in files_under("core", suffixes=("",))
               if re.search(r"support|util|helpers", os.path.basename(p), re.I)]
        self.assertEqual(bad, [], "files named for no concept")

    def test_layering(self):
        rules = [("core/numerics", ("cicada/runtime/", "cicada/block.hpp", "cicada/component.hpp", "cicada/plugin.hpp")),
                 ("plugins", ("cicada/runtime/",)),
                 ("core/runtime", ("hosts/",))]
        for folder, forbidden in rules:
            for path in files_under(folder):
                for inc in includes_of(path):
                    self.assertFalse(inc.startswith(forbidden),
                                     f"{os.path.relpath(path, ROOT)} includes {inc}: against the layering")


if __name__ == "__main__":
    unittest.main()
