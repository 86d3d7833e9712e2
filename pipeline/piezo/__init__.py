"""piezo"""
