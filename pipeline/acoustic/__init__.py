"""acoustic"""
