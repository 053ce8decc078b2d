"""Showing plans to people: terminal tables now, pictures later."""
