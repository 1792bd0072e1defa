"""Surface syntax (SPEC 1): terms, the Lark grammar and parser, the printer."""
