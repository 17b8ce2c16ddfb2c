import json,sys,collections
for f in sys.argv[1:]:
    ev=[e for e in json.load(open(f)) if e.get('ph')=='X']
    bytid=collections.defaultdict(list)
    for e in ev: bytid[e['tid']].append(e)
    selft=collections.Counter(); cnt=collections.Counter(); total=0
    for tid,es in bytid.items():
        es.sort(key=lambda e:(e['ts'],-e['dur']))
        stack=[]
        for e in es:
            e['child']=0.0
            while stack and stack[-1]['ts']+stack[-1]['dur']<=e['ts']+1e-6:
                stack.pop()
            if stack: stack[-1]['child']+=e['dur']
            else: total+=e['dur']
            stack.append(e)
        for e in es:
            selft[e['name']]+=e['dur']-e['child']; cnt[e['name']]+=1
    print(f, 'top-level total ms per step', total/200/1000)
    for n,t in selft.most_common(22): print(f"  {t/200/1000:7.3f} ms/step  {cnt[n]/200:6.1f}/step  {n}")
