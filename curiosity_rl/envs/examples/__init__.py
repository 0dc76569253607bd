"""Example tasks: the smallest complete tasks, as templates for new ones (docs/env.md "Adding a task")."""
