"""The web status page: one static HTML page whose scripts (ES modules) read the REST API.

``static/app.js`` (the study list, the study view, live refresh),
``static/panel.js`` (the design panel), ``static/charts.js`` (canvas charts)
and ``static/dom.js`` (helpers) need no build step and load nothing from
outside the server. Everything the page shows is inserted as text nodes
(never as HTML), so names, designs and failure reasons are always escaped.
One refresh runs at a time (the next is scheduled when it ends, every two
seconds or ``?refresh=MS``), and it asks only for what changed: the study
list, then, when the selected study moved, the evaluations finished since
its cursor (``/studies/{id}/finished?after=``) and the newest rows. The
page's one inline script asks for the first refresh's answers as soon as the
HTML arrives, while the modules load; the content security policy allows
that script by its hash (:data:`INLINE_SCRIPTS`), and no other.
"""

import base64
import hashlib
import re
from pathlib import Path

from fastapi import APIRouter
from fastapi.responses import HTMLResponse

STATIC = Path(__file__).parents[1] / "static"
PAGE = (STATIC / "index.html").read_text()
#: The page's inline script (it asks for the first answers before the modules
#: arrive) as the content security policy names it: its SHA-256, base64.
INLINE_SCRIPTS = tuple(
    "sha256-" + base64.b64encode(hashlib.sha256(text.encode()).digest()).decode()
    for text in re.findall(r"<script>(.*?)</script>", PAGE, re.S)
)

router = APIRouter(include_in_schema=False)


@router.get("/", response_class=HTMLResponse)
def status_page() -> HTMLResponse:
    return HTMLResponse(PAGE)
