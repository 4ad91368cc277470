"""``python -m swimmers.paper``: check the paper's claims (:func:`swimmers.paper.main`)."""

from .plugin import main

raise SystemExit(main())
