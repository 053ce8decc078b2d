"""Showing plans to people: the terminal table, the Gantt chart, the plan graph and the scene."""
