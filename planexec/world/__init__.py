"""planexec.world"""
