"""package.xml and setup.py describe the same package."""

import re
import xml.etree.ElementTree as ET
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_setup_py_matches_package_xml() -> None:
    manifest = ET.parse(ROOT / 'package.xml').getroot()
    setup = (ROOT / 'setup.py').read_text()
    assert re.search(r"package_name = '(\w+)'", setup).group(1) == manifest.findtext('name')
    assert f"version='{manifest.findtext('version')}'" in setup
