"""Surface syntax (docs/logs.md#syntax-of-every-file): terms, the lexical rules (lexis), the Lark grammar and parser, error messages (diagnose), the printer."""
