"""Language models behind one small interface: a backend completes a chat request."""
