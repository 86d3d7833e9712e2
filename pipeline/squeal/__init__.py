"""squeal"""
