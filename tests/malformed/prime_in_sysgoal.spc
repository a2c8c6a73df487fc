# expect: 3:15: primed variable x' in SYSGOAL: primes (next values) are
SYS: x;
SYSGOAL: []<> x';
