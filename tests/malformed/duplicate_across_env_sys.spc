# expect: 3:8: variable 'x' is declared twice (first in ENV at line 2,
ENV: x;
SYS: y x;
