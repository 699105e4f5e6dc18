"""ivpc.checker"""
