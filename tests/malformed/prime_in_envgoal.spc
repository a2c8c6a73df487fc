# expect: 4:16: primed variable e' in ENVGOAL: primes (next values) are
ENV: e;
SYS: x;
ENVGOAL: []<> !e';
