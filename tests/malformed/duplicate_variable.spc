# expect: 2:10: variable 'x' is declared twice (first in SYS at line 2,
SYS: x y x;
