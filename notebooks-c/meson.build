# notebooks-c
