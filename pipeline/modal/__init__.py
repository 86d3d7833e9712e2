"""modal"""
