"""Surface syntax (SPEC 1): terms, the lexical rules (lexis), the Lark grammar and parser, error messages (diagnose), the printer."""
