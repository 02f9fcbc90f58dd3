"""planexec.exec"""
