bank: {operators: ["/work/main/phri-demo/pipeline/operator.yaml"]}
held_out: {operators: ["/work/main/phri-demo/pipeline/operator.yaml"]}
