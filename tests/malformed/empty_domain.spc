# expect: 2:6: empty domain [5,2] of 'y': the lower bound must not exceed
SYS: y [5,2];
