"""Land (the shore as a solid): field and compiled kernel."""
