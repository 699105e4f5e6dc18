"""ivpc.codegen"""
