"""The results index matches the results pages (issue 25 item 9).

docs/results/README.md's table links every page in docs/results/ (every *.md but the README) and
nothing that is not there, and every page states its run time ("wall time", "run time", "took",
or "not measured" where nobody measured it).
Environment: CICADA_SOURCE_DIR.
"""
import os
import re
import unittest

RESULTS = os.path.join(os.environ["CICADA_SOURCE_DIR"], "docs", "results")


class ResultsIndex(unittest.TestCase):
    def pages(self):
        return sorted(f for f in os.listdir(RESULTS) if f.endswith(".md") and f != "README.md")

    def test_the_index_lists_every_page_and_only_those(self):
        with open(os.path.join(RESULTS, "README.md")) as f:
            index = f.read()
        listed = sorted(set(re.findall(r"^\| \[[^]]+\]\(([^)]+\.md)\)", index, re.M)))
        self.assertEqual(listed, self.pages())

    def test_every_page_states_its_run_time(self):
        for page in self.pages():
            with open(os.path.join(RESULTS, page)) as f:
                text = f.read()
            self.assertRegex(text, re.compile(r"wall time|run time|\bwall\b|took|not measured", re.I), page)


if __name__ == "__main__":
    unittest.main()
