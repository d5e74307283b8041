"""The foundation: errors, the parameter schema, the ops back-ends, safe input, atomic files, tables."""
