"""Benchmark generators (`tampddl bench generate`) and campaign helpers."""
