"""The browser studio: people demonstrate primitives on a virtual tabletop; events go to SQLite and out
as demonstration logs (docs/studio.md)."""
