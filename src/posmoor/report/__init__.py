"""Requirements report of a POSMOOR design: HTML from a Jinja2 template with the plots embedded
(issue 15 item 4)."""
