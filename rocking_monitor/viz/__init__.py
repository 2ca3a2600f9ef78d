"""Views: Rerun logging of states and deck motion."""
